"""Layer 1: the closed-form theory (NumPy only).

* :mod:`~vibrosync.theory.params`: the validated parameter set, presets, parameter files;
* :mod:`~vibrosync.theory.conventions`: the paper's reading and the consistent one;
* :mod:`~vibrosync.theory.modal`: natural frequencies and modes (Eq. 11-14);
* :mod:`~vibrosync.theory.response`: steady-state response, absorption, trajectories
  (Eq. 10, 15), the exact damped receptances;
* :mod:`~vibrosync.theory.synchronization`: synchronization and stability (Eq. 20-27).

Imports: layer 0 (errors, numeric and I/O helpers) only.
"""

"""Layer 2: the machine.

* :mod:`~vibrosync.machine.motors`: motor models (ideal drive, Kloss, d-q, free rotor) usable
  from Python and from compiled code, motor data and their defaults;
* :mod:`~vibrosync.machine.dynamics`: the equations of motion derived with SymPy from the
  paper's energies, the packed parameter and state layouts, the compiled right-hand side;
* :mod:`~vibrosync.machine.sizing`: loads, motor sizing, operating points, stability.

Imports: layers 0-1 (params and the closed-form theory) only.
"""

"""Layer 5: analysis built on the machine and its simulations.

* :mod:`~vibrosync.analysis.averaging`: the averaged phase dynamics of the whole
  electromechanical model by shooting (:mod:`~vibrosync.analysis.period_map`,
  :mod:`~vibrosync.analysis.orbits`);
* :mod:`~vibrosync.analysis.locking`: the locking range of a motor parameter by bracketing
  simulations, and the Adler law.

Imports: layers 0-4.
"""

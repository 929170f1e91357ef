"""beetdem.calibrate — sweeps over processes and the paper's calibration pipelines.

runner      :func:`~.runner.run_many` (process pool, input order, resumable store)
beet_steel  the paper's beet–steel pipeline (Tables 2–4, Eqs. 6–8, validation)
"""

from beetdem.calibrate.runner import ResultStore, run_key, run_many

__all__ = ["ResultStore", "run_key", "run_many"]

"""Weight tuning by batch simulation (``maps-console tune``, docs/scaling.md).

The driver (``search``) asks Optuna's sampler for parameter sets and tells it their scores; the
workers (``jobs.run_job``, on a local process pool or on Ray) only play seeded sessions.
"""

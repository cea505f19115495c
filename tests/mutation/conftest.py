"""The mutation tool is run by hand (``python tests/mutation/run_mutants.py``), never collected."""

collect_ignore = ["run_mutants.py", "mutants.py"]

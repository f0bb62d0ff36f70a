"""The benchmark's harness, above the env package: worker pools and Ray tasks (``workers``),
statistics (``stats``), results files and tables (``report``), plots of a walk (``plots``),
the held-out ledger (``ledger``), an interrupted walk's episodes (``partial``) and merging
walks made apart (``merge``). The env package keeps what defines the benchmark: its suites and
the scoring of one episode (``biped_slope_env.benchmark``)."""

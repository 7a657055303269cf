"""The commands that reproduce the README's numbers (``benchmark``, ``train_agent``,
``train_rllib``), their shared helpers (``_*.py``) and, in :mod:`scripts.studies`, the
research studies; ``scripts/README.md`` is the index of them all.

Each script has a ``@dataclass Args`` and ``main(args) -> results`` so tests can
run it at tiny budgets; run one as ``python -m scripts.<name> --help`` (a study as
``python -m scripts.studies.<name> --help``)."""

"""Research studies: figures, validations, tuning, closed-loop studies, probes, the
paper reproduction and the forecasters' training; ``scripts/README.md`` says which page,
figure or results file each one writes.

Each study has a ``@dataclass Args`` and ``main(args)`` so tests can run it at tiny
budgets; run one from the repository root as ``python -m scripts.studies.<name> --help``."""

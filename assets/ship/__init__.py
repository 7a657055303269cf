"""The frigate's hydrodynamic table (``frigate_raos.npz`` / ``.json``), computed
offline by ``scripts/studies/compute_raos.py``."""

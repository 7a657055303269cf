"""Shipped SB3 landing policies (model .zip, VecNormalize .pkl, training .json)."""

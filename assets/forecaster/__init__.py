"""Shipped deck-motion forecaster weights (torch-free exports + metadata)."""

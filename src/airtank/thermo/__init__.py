"""Thermodynamic models: heat transfer, polytropic relations, stored energy."""

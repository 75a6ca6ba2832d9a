"""Figures and animations of simulations (at the edge: physics never imports this)."""

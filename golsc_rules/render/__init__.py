"""Renderers: IR rules back to canonical FOL and to structured English."""

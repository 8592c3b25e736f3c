"""Errata measurements, the stress battery and the GS4 preset stability table."""

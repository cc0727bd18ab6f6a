"""LTL front end: formula trees, co-safety, templates, progression, and the Spot adapter."""

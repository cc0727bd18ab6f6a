"""Training loops and their side effects: seeding, checkpoints, metrics files."""

"""The LTL explorer (§3.2): goal tracking, plausibility, hypotheses, planning and pursuit."""

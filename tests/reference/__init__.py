"""Independent reference implementations used only by the tests (no Pinocchio, no pinsusp)."""

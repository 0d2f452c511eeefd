"""rovi_system."""

"""bullet_sim."""

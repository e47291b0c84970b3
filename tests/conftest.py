"""Suite-wide test settings: hypothesis runs derandomized (a fixed seed), so every run draws the same examples."""
from hypothesis import settings

settings.register_profile("bench", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("bench")

"""NumPy backend of legdyn: ``from generated.numpy import <model>``."""

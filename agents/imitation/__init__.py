"""Imitation learning: segment demonstrations into skills and reproduce them."""

"""Figures (matplotlib) and, later, videos: the only package that imports matplotlib."""

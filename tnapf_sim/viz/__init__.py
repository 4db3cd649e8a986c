"""Figures (matplotlib) and videos (PIL frames, imageio): the only package that imports matplotlib."""

"""sphkit_viewer: browser replay of sphkit runs (viser)."""

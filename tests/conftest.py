"""The tests folder is on sys.path (for the shared helpers here, e.g. ``pinned``)."""

"""Studies: a parameter table plus a score function on a prepared Simulator (determination,
matching, the chapter-9 optimisations and the section-10.3 questions)."""

"""Exports of a bowler and its delivery to other tools: OpenSim (fastbowl.export.opensim,
docs/opensim.md). ``delivery`` evaluates a run sample by sample (no opensim needed)."""

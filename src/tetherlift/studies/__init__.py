"""Studies: many missions flown and tabulated (sweeps, the Fig. 4 split study, planner and
controller comparisons). They orchestrate scenarios, the loop and the analysis."""

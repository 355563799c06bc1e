"""Studies of the code rather than of a campaign: accuracy (what accuracy
costs, docs/ACCURACY.md) and sched_sim (the scheduler model, docs/SCALING.md).
Run them from the source tree: python3 -m vibrobed.studies.accuracy ..."""

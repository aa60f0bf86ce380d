"""The continuation core: AUTO's run constants, the model ready to run, the run step and
the one both-ways driver, THE settling step of a run's events, one curve, and a curve's
files on disk (docs/architecture.rst)."""

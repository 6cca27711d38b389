"""The states of a campaign: the stratified sampler of the nominal and robust sets and the
share of ``--samples`` each set gets."""

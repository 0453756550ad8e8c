"""Retrievals from a dataset's measurements that more than one reader shares: the hydrostatic descent arc
(:mod:`.descent`), used by the validation's cross-sensor checks and by the reconstruction."""

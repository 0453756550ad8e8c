"""Monte Carlo dispersion campaigns (docs/campaign.md): run, resume, store, summarise and replay."""
from .runner import campaign_run_scenario, run_campaign
from .store import load_runs

__all__ = ["campaign_run_scenario", "load_runs", "run_campaign"]

"""Load-case campaigns (issue 18, §1): a table of cases (cases.py), one HDF5 result per case
with resume (store.py), run serially or on dask.distributed (runners.py, execute.py), and the
per-case figures, the operational mix and plots over a parameter (aggregate.py).
docs/campaign.md describes the definition, the schedulers and the faults."""

from .cases import Campaign, Case, case_key, load_campaign
from .runners import Summary, run_campaign

__all__ = ["Campaign", "Case", "Summary", "case_key", "load_campaign", "run_campaign"]

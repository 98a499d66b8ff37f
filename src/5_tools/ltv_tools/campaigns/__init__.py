"""Monte Carlo campaigns of the trajectory dispersion (paper section 6.3, Tables 13-14, Figures 30-35).

* :mod:`.members`: a member's seed, the campaign's arguments and configuration, a member's row, a chunk flown;
* :mod:`.executors`: the chunks flown here, by forked workers, on a Dask cluster, or as ROS graphs;
* :mod:`.progress`: the campaign's progress bar and its workers' progress reports;
* :mod:`.rows`: ``members.csv`` / ``members.parquet`` written as the chunks finish, read back;
* :mod:`.statistics`: the statistics over the landed members, beside Tables 13-14, and their table;
* :mod:`.campaign`: a whole campaign (:func:`run_campaign`) and one member re-flown (:func:`fly_only`);
* :mod:`.deployment`: a ``dask scheduler`` + ``dask worker`` deployment on this machine (tests, benchmarks).

The campaign's figures are drawn by :mod:`ltv_tools.figures.campaign`.
"""
from .campaign import fly_only, load_trajectories, run_campaign, write_campaign_files
from .executors import WorkerError, connect, forking_available
from .members import (
                      BEAM_MEMBERS,
                      MAX_CAMPAIGN_SEED,
                      MAX_RUNS,
                      ROW_FIELDS,
                      SEED_RULE,
                      TRAJECTORY_EVERY,
                      CampaignError,
                      campaign_config,
                      check_arguments,
                      fly_chunk,
                      member_seed,
)
from .progress import Progress
from .rows import MemberStream, columns_of, read_rows, rows_csv
from .statistics import (
                      GATE_PATHS,
                      gate_values,
                      small_campaign_warning,
                      summarise_campaign,
                      summarise_columns,
                      table_markdown,
)

__all__ = ["BEAM_MEMBERS", "GATE_PATHS", "MAX_CAMPAIGN_SEED", "MAX_RUNS", "ROW_FIELDS", "SEED_RULE", "TRAJECTORY_EVERY",
           "CampaignError", "MemberStream", "Progress", "WorkerError", "campaign_config", "check_arguments",
           "columns_of", "connect", "fly_chunk", "fly_only", "forking_available", "gate_values", "load_trajectories",
           "member_seed", "read_rows", "rows_csv", "run_campaign", "small_campaign_warning", "summarise_campaign",
           "summarise_columns", "table_markdown", "write_campaign_files"]

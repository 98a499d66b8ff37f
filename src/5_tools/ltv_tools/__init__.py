"""Tools over runs: recordings, replay, Rerun, campaigns, envelope, figures, report, gates, JUnit."""

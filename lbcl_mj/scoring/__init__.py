"""The truth after the loop (D6): the truth scores of a run's record (``truth``) and its
metrics (``metrics``)."""

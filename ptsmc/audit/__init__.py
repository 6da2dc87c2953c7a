"""The audit: the claims ledger, the LMI report and ``reproduce`` (every artefact of the paper)."""

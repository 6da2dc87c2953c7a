"""The problem: the paper's data and model (Table 2, eq. 1-8, 66-67, section 6's scenarios)."""

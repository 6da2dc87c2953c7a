"""The paper's data files (Table 2, eq. (67), Remark 3, section 6), shipped as ``ptsmc.data``."""

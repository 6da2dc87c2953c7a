"""pytest configuration for the notebooks (run by nbval, see pyproject.toml).

Kernels inherit this process's environment (``--nbval-current-env``). Matplotlib is set to the
non-interactive Agg backend before any kernel starts, as in the documented execution command
``MPLBACKEND=Agg jupyter nbconvert --execute``, so the notebooks run headless in CI. Notebooks that
want their figures stored as PNG outputs say ``%matplotlib inline`` (headless as well).
"""

import os

os.environ["MPLBACKEND"] = "Agg"

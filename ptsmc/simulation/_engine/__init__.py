"""The compiled batch engine behind :mod:`ptsmc.simulation.simulate`; nothing else imports it."""

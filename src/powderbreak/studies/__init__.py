"""Studies that run the models at ladders of resolution: error against run time."""

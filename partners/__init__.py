"""Human-modelled partner models: players that respond to what the other seat does."""

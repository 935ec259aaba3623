"""granflow: event-driven simulation of granular shear flows."""

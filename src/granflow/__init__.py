"""granflow: event-driven simulation of granular shear flows."""

__version__ = "0.1.0"

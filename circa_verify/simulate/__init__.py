"""The discrete-event simulator of the real-time subsystem."""

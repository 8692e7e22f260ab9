"""Execution backends: the only modules that know how particle bodies are launched."""

"""Orchestration: runs mapping, planning and driving end to end and collects their metrics."""

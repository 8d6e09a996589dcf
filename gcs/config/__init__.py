"""Scenario configuration: pydantic models validated at the edge and passed down explicitly."""

from gcs.config.loader import ScenarioError, load_scenario, scenario_from_dict
from gcs.config.scenario import Scenario

__all__ = ["Scenario", "ScenarioError", "load_scenario", "scenario_from_dict"]

"""Type stubs of cavoid._native, the Rust extension (pyo3). Use the documented wrappers in
:mod:`cavoid`; these functions return JSON text that the wrappers parse."""

import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

__version__: str

class ScenarioError(ValueError):
    """Bad input (the CLI's exit code 2); the message names the field path and constraint."""

class SimulationError(RuntimeError):
    """A run the floating-point arithmetic cannot carry (the CLI's exit code 3)."""

class Scenario:
    """A validated scenario, planted case or corpus entry."""

    @staticmethod
    def from_json(text: str) -> Scenario: ...
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> Scenario: ...
    @staticmethod
    def from_file(path: Union[str, os.PathLike[str]]) -> Scenario: ...
    @staticmethod
    def example_a() -> Scenario: ...
    @staticmethod
    def example_b() -> Scenario: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def case_json(self) -> str: ...
    def claim_json(self) -> Optional[str]: ...
    @property
    def source(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def stress(self) -> str: ...
    @property
    def is_plain(self) -> bool: ...
    @property
    def n_agents(self) -> int: ...
    @property
    def dimension(self) -> int: ...

def simulate(
    scenario: Scenario,
    *,
    seed: Optional[int] = None,
    mode: Optional[str] = None,
    horizon: Optional[float] = None,
    step: Optional[float] = None,
    record_every: Optional[int],
    every_pair: bool = False,
) -> Tuple[str, Optional[Dict[str, Optional[np.ndarray]]]]: ...
def certify(
    scenario: Scenario,
    *,
    variant: str = "paper",
    attack: Optional[int] = None,
    seed: int = 0,
    corpus: Optional[str] = None,
) -> str: ...
def falsify(
    scenario: Scenario,
    *,
    method: str = "cmaes",
    property: str = "auto",
    budget: int = 1000,
    seed: int = 0,
    time_limit: Optional[float] = None,
    shard: Optional[str] = None,
    threads: Optional[int] = None,
    position_box: Optional[float] = None,
    target_box: Optional[float] = None,
    speed: Optional[float] = None,
    min_separation: Optional[float] = None,
    noise: str = "auto",
    knots: int = 3,
    noise_radius: Optional[float] = None,
    horizon: Optional[float] = None,
    keep_going: bool = False,
    stop_on_any: bool = False,
    corpus: Optional[str] = None,
    validate: str = "auto",
) -> str: ...
def bracket(
    scenario: Scenario,
    *,
    hypothesis: str,
    budget: int = 300,
    seed: int = 0,
    method: str = "cmaes",
    knots: int = 3,
    scan: int = 6,
    refine: int = 6,
    tolerance: float = 0.05,
    time_limit: float = 10.0,
    variant: str = "both",
    shard: Optional[str] = None,
    threads: Optional[int] = None,
    horizon: Optional[float] = None,
    corpus: Optional[str] = None,
) -> str: ...
def validate(
    scenario: Scenario,
    *,
    max_width: float = 1.0,
    step: Optional[float] = None,
    enclosures: bool = False,
) -> str: ...
def interrupt() -> None: ...

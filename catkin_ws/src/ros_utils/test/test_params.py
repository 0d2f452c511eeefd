"""ros_utils.params: typed loading, unknown keys, nested configs and validation."""
import dataclasses
from typing import List, Optional, Tuple

import pytest

from ros_utils.params import ConfigError, load_config, load_yaml_config, to_dict


@dataclasses.dataclass
class Gains:
    kp: float = 800.0
    kd: float = 200.0

    def validate(self):
        if self.kp <= 0 or self.kd <= 0:
            raise ValueError(f"gains must be positive, got kp={self.kp}, kd={self.kd}")


@dataclasses.dataclass
class ControllerConfig:
    joints: List[str] = dataclasses.field(default_factory=lambda: ["joint1"])
    gains: Gains = dataclasses.field(default_factory=Gains)
    rate_hz: int = 100
    home: Tuple[float, float] = (0.0, 1.0)
    frame: Optional[str] = None
    enabled: bool = True


def test_defaults_and_values():
    config = load_config(ControllerConfig, {"rate_hz": 50, "gains": {"kp": 10}, "home": [1, 2]})
    assert config.rate_hz == 50 and config.gains.kp == 10.0 and config.gains.kd == 200.0
    assert config.home == (1.0, 2.0) and isinstance(config.home[0], float)
    assert to_dict(config)["gains"] == {"kp": 10.0, "kd": 200.0}


@pytest.mark.parametrize("mapping, message", [
    ({"rate": 5}, "unknown key"),
    ({"rate_hz": 1.5}, "must be an integer"),
    ({"gains": {"kp": "high"}}, "config/gains: 'kp' must be a number"),
    ({"gains": {"kp": -1.0}}, "gains must be positive"),
    ({"joints": "joint1"}, "must be a list"),
    ({"home": [1.0]}, "2 elements"),
    ({"enabled": 1}, "true or false"),
    ({"gains": {"kp": float("nan")}}, "finite"),
])
def test_errors_name_the_key(mapping, message):
    with pytest.raises(ConfigError, match=message):
        load_config(ControllerConfig, mapping)


def test_yaml(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("controller:\n  rate_hz: 20\n  joints: [a, b]\n")
    assert load_yaml_config(ControllerConfig, path, "controller").joints == ["a", "b"]
    with pytest.raises(ConfigError, match="missing section"):
        load_yaml_config(ControllerConfig, path, "other")
    with pytest.raises(ConfigError, match="no such file"):
        load_yaml_config(ControllerConfig, tmp_path / "nope.yaml")

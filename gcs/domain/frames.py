"""Local NED about a geodetic home <-> WGS-84 lat/lon/alt (tangent-plane approximation).

Accurate to centimetres over the 50 km search area (equirectangular about home); that is
what MAVLink GLOBAL_POSITION_INT needs and what PX4's map projection does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

EARTH_RADIUS_M = 6_371_000.0


@dataclass(frozen=True, slots=True)
class GeoOrigin:
    """Home: geodetic origin of the local frame."""

    lat_deg: float
    lon_deg: float
    alt_m: float

    def ned_to_geodetic(
        self, north_m: float, east_m: float, down_m: float
    ) -> tuple[float, float, float]:
        """Local NED metres -> (lat_deg, lon_deg, alt_m AMSL)."""
        lat0 = math.radians(self.lat_deg)
        lat = self.lat_deg + math.degrees(north_m / EARTH_RADIUS_M)
        lon = self.lon_deg + math.degrees(east_m / (EARTH_RADIUS_M * math.cos(lat0)))
        return lat, lon, self.alt_m - down_m

    def geodetic_to_ned(
        self, lat_deg: float, lon_deg: float, alt_m: float
    ) -> tuple[float, float, float]:
        """(lat_deg, lon_deg, alt_m AMSL) -> local NED metres."""
        lat0 = math.radians(self.lat_deg)
        north = math.radians(lat_deg - self.lat_deg) * EARTH_RADIUS_M
        east = math.radians(lon_deg - self.lon_deg) * EARTH_RADIUS_M * math.cos(lat0)
        return north, east, self.alt_m - alt_m

    def ned_to_geodetic_e7(self, ned_m: np.ndarray) -> np.ndarray:
        """Vectorized: (N, 3) NED -> (N, 3) int [lat_e7, lon_e7, alt_mm] as MAVLink carries them."""
        ned = np.asarray(ned_m, dtype=float).reshape(-1, 3)
        lat0 = math.radians(self.lat_deg)
        lat = self.lat_deg + np.degrees(ned[:, 0] / EARTH_RADIUS_M)
        lon = self.lon_deg + np.degrees(ned[:, 1] / (EARTH_RADIUS_M * math.cos(lat0)))
        alt = self.alt_m - ned[:, 2]
        return np.stack(
            [np.round(lat * 1e7), np.round(lon * 1e7), np.round(alt * 1000.0)], axis=1
        ).astype(np.int64)

"""Local NED/ENU metres <-> latitude and longitude around a reference point, the way PX4 does it.

PX4 projects its local frame onto the globe with an azimuthal equidistant projection around the EKF origin on a
sphere of radius 6 371 000 m (`lib/geo`, CONSTANTS_RADIUS_OF_EARTH). The emulator uses the same projection, so
GLOBAL_POSITION_INT, GPS_RAW_INT, HOME_POSITION and the global setpoints agree with LOCAL_POSITION_NED the way
they do on PX4.
"""
import math
from typing import Tuple

EARTH_RADIUS_M = 6371000.0


class MapProjection:
    """Azimuthal equidistant projection around (ref_lat_deg, ref_lon_deg)."""

    def __init__(self, ref_lat_deg: float, ref_lon_deg: float):
        if not (math.isfinite(ref_lat_deg) and math.isfinite(ref_lon_deg)
                and -90.0 <= ref_lat_deg <= 90.0 and -180.0 <= ref_lon_deg <= 180.0):
            raise ValueError("reference position (%r, %r) is not a latitude/longitude" % (ref_lat_deg, ref_lon_deg))
        self.ref_lat_deg = float(ref_lat_deg)
        self.ref_lon_deg = float(ref_lon_deg)
        self._lat0 = math.radians(ref_lat_deg)
        self._lon0 = math.radians(ref_lon_deg)
        self._sin_lat0 = math.sin(self._lat0)
        self._cos_lat0 = math.cos(self._lat0)

    def project(self, lat_deg: float, lon_deg: float) -> Tuple[float, float]:
        """(north_m, east_m) of a latitude/longitude."""
        lat = math.radians(lat_deg)
        d_lon = math.radians(lon_deg) - self._lon0
        sin_lat, cos_lat = math.sin(lat), math.cos(lat)
        cos_d_lon = math.cos(d_lon)
        arg = min(1.0, max(-1.0, self._sin_lat0 * sin_lat + self._cos_lat0 * cos_lat * cos_d_lon))
        c = math.acos(arg)
        k = 1.0 if abs(c) < 1e-12 else c / math.sin(c)
        north = k * (self._cos_lat0 * sin_lat - self._sin_lat0 * cos_lat * cos_d_lon) * EARTH_RADIUS_M
        east = k * cos_lat * math.sin(d_lon) * EARTH_RADIUS_M
        return north, east

    def reproject(self, north_m: float, east_m: float) -> Tuple[float, float]:
        """(lat_deg, lon_deg) of a local (north, east) offset."""
        x = north_m / EARTH_RADIUS_M
        y = east_m / EARTH_RADIUS_M
        c = math.hypot(x, y)
        if c < 1e-15:
            return self.ref_lat_deg, self.ref_lon_deg
        sin_c, cos_c = math.sin(c), math.cos(c)
        lat = math.asin(max(-1.0, min(1.0, cos_c * self._sin_lat0 + x * sin_c * self._cos_lat0 / c)))
        lon = self._lon0 + math.atan2(y * sin_c, c * self._cos_lat0 * cos_c - x * self._sin_lat0 * sin_c)
        lon_deg = (math.degrees(lon) + 180.0) % 360.0 - 180.0
        return math.degrees(lat), lon_deg


def valid_lat_lon(lat_deg: float, lon_deg: float) -> bool:
    return (math.isfinite(lat_deg) and math.isfinite(lon_deg) and -90.0 <= lat_deg <= 90.0
            and -180.0 <= lon_deg <= 180.0)

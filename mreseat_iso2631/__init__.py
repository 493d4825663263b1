"""ISO 2631-1:1997 whole-body vibration evaluation (thesis section 3.2).

Frequency weightings (Annex A) as exact analog responses and causal digital filters,
weighted rms, running rms / MTVV, VDV, crest factor, comfort reactions (Table 3.1) and
1/3-octave band rms. numpy/scipy only; no ROS imports.
"""

from mreseat_core.errors import ParameterError
from mreseat_iso2631.band_rms import BandSpectrum, band_sum_rms, third_octave_rms
from mreseat_iso2631.bands import PREFERRED_CENTRES_HZ, third_octave_bands
from mreseat_iso2631.comfort import COMFORT_TABLE, comfort_label, comfort_reactions
from mreseat_iso2631.digital import (
    DigitalDeviation,
    apply_weighting,
    digital_error,
    digital_sos,
    minimum_sample_rate_hz,
)
from mreseat_iso2631.evaluation import (
    Iso2631Result,
    crest_factor,
    evaluate,
    mtvv,
    running_rms,
    vdv,
    weighted_rms,
)
from mreseat_iso2631.weighting import (
    WEIGHTINGS,
    AnalogStage,
    WeightingParameters,
    analog_ba,
    analog_stages,
    analog_zpk,
    available_weightings,
    get_weighting,
    register_magnitude_weighting,
    weighting_magnitude,
    weighting_response,
)

__all__ = [
    "COMFORT_TABLE",
    "PREFERRED_CENTRES_HZ",
    "WEIGHTINGS",
    "AnalogStage",
    "BandSpectrum",
    "DigitalDeviation",
    "Iso2631Result",
    "ParameterError",
    "WeightingParameters",
    "analog_ba",
    "analog_stages",
    "analog_zpk",
    "apply_weighting",
    "available_weightings",
    "band_sum_rms",
    "comfort_label",
    "comfort_reactions",
    "crest_factor",
    "digital_error",
    "digital_sos",
    "evaluate",
    "get_weighting",
    "minimum_sample_rate_hz",
    "mtvv",
    "register_magnitude_weighting",
    "running_rms",
    "third_octave_bands",
    "third_octave_rms",
    "vdv",
    "weighted_rms",
    "weighting_magnitude",
    "weighting_response",
]

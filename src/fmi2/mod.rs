//! The MpsCrack FMU: the engine bound to the generic FMI 2.0 layer.

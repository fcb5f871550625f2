//! The MpsCrack interface.

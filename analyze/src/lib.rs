//! The analyzer of recorded runs (runout, profiles, failure plane,
//! detachment, rod order, fits, figures). It reads files only through the
//! `schemas` reader; both are being built on top of the recorder.

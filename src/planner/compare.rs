//! `compare`: given layouts evaluated side by side on one case.

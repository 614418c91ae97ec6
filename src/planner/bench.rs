//! `bench`: the regression record of optimum results.

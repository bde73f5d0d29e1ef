//! The contact phase of the vehicle: the paper's four-wheel model, the
//! two-wheel tip phase and rolled over (docs/model.md §1.3).

/// Contact phase of the vehicle model (docs/model.md §1.3).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum ContactPhase {
    /// All four wheels on the ground: the paper's model, |R| < 1.
    #[default]
    FourWheel,
    /// Two wheels lifted; the vehicle pivots about its outer contact line.
    Tipping,
    /// The centre of gravity passed over the outer wheels: the truck falls on its side.
    RolledOver,
}

//! `declare_terms!`: turns the table of objective terms into everything that lists them.
//!
//! From one row per term it derives the `Term` enum (variants in table order,
//! `COUNT`, `ALL`, names, default weights, which terms read tip Jacobians, lookup by name),
//! the re-export of each term's type, the `Terms` storage with one field per
//! term, its uniform construction and its `match` dispatch. Dispatch is static: every arm
//! calls one concrete type's `ObjectiveTerm::eval`.

/// Expands the term table; invoked once, in `objective/term.rs`.
///
/// Each row: doc comments, then `Type, module, "cik.toml key", default weight, reads tip
/// Jacobians;`. The module is the file (a sibling of `term.rs`) that holds the type; it also
/// names the term's field in `Terms`.
macro_rules! declare_terms {
    ($(
        $(#[$doc:meta])*
        $ty:ident, $module:ident, $name:literal, $weight:literal, $tip_jacobians:literal;
    )+) => {
        $(pub use super::$module::$ty;)+

        /// An objective term: one row of the table in `objective/term.rs`, in evaluation order.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(usize)]
        pub enum Term {
            $($(#[$doc])* $ty,)+
        }

        impl Term {
            /// Number of terms.
            pub const COUNT: usize = [$(stringify!($ty)),+].len();

            /// Every term, in index (and evaluation) order.
            pub const ALL: [Self; Self::COUNT] = [$(Self::$ty),+];

            /// Every term's default weight, by index.
            pub const DEFAULT_WEIGHTS: [f64; Self::COUNT] = [$($weight),+];

            /// The kebab-case name: the term's key under `[weights]` in `cik.toml`, in reports,
            /// and on the wire (`RobotInfo::term_names`).
            #[must_use]
            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$ty => $name,)+
                }
            }

            /// Whether the term reads the chains' tip Jacobians (computed only when a term
            /// that reads them is evaluated).
            #[must_use]
            pub const fn reads_tip_jacobians(self) -> bool {
                match self {
                    $(Self::$ty => $tip_jacobians,)+
                }
            }
        }

        // `Term::ALL[i]` is the term of index `i`: the weight and value arrays rely on it.
        const _: () = {
            let mut i = 0;
            while i < Term::COUNT {
                assert!(Term::ALL[i] as usize == i);
                i += 1;
            }
        };

        /// Every term's object, one field per row of the term table, named after its file.
        #[derive(Debug, Clone)]
        pub struct Terms {
            $(
                #[doc = concat!("The `", $name, "` term.")]
                pub $module: $ty,
            )+
        }

        impl Terms {
            /// Every term, each built by its `ObjectiveTerm::build`. Allocates: call at set-up.
            pub(crate) fn new(build: &TermBuild<'_>) -> Self {
                Self {
                    $($module: <$ty as ObjectiveTerm>::build(build),)+
                }
            }

            /// Evaluates `term`: adds `weight * d value / dq` to `grad` and returns the
            /// unweighted value.
            #[inline]
            pub(crate) fn eval(
                &mut self,
                term: Term,
                ctx: &EvalContext<'_>,
                weight: f64,
                grad: &mut [f64],
            ) -> f64 {
                match term {
                    $(Term::$ty => ObjectiveTerm::eval(&mut self.$module, ctx, weight, grad),)+
                }
            }
        }
    };
}

pub(crate) use declare_terms;

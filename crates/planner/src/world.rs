//! The grounded world a plan runs in: what each atom of the task automaton means in the
//! scene, and which atoms hold at a pose (`docs/grounding.md`).
//!
//! - `near[r]` (and a plain proposition `r`, read as `near[r]`) holds when the robot base
//!   centre is within θ, in the plane, of any instance `r` resolved to.
//! - `pick[r]` is an event: it holds at the instant the robot picks an instance of `r`
//!   (which requires `near` that instance and an empty gripper).
//! - `release[r, s]` is an event: it holds at the instant the robot releases the held
//!   instance of `r` while near an instance of `s`.
//!
//! Objects move: a held object travels with the robot (every `near` atom of it holds
//! while it is carried) and a released object rests at the receptacle's position.

use limp_crd::{Grounder, Referent, Resolution, SemanticMap};
use limp_ltl::{Atom, Skill};
use limp_tpsm::NearDisc;
use nalgebra::Point2;

use crate::error::Error;

/// What one automaton atom means in the scene.
#[derive(Debug, Clone, PartialEq)]
pub enum GroundedAtom {
    /// `near[r]` or a plain proposition: the instances of `r` (indices into the map).
    Near {
        /// Matching instances.
        instances: Vec<usize>,
    },
    /// `pick[r]`: the instances of `r` that may be picked.
    Pick {
        /// Matching instances.
        instances: Vec<usize>,
    },
    /// `release[r, s]`: the instances of `r` that may be released and of `s` to release at.
    Release {
        /// Instances of the released object `r`.
        objects: Vec<usize>,
        /// Instances of the receptacle `s`.
        places: Vec<usize>,
    },
}

/// One resolved referent of the formula, for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferentGrounding {
    /// The descriptor in canonical form.
    pub crd: String,
    /// Its resolution, with the explanation.
    pub resolution: Resolution,
}

/// Where the movable objects are: which one the robot holds and where released ones
/// rest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Carry {
    /// The held instance, if any.
    pub held: Option<usize>,
    /// Instances moved by a release, with their new planar positions.
    pub moved: Vec<(usize, Point2<f64>)>,
}

/// The atoms of a task automaton grounded in one semantic map.
#[derive(Debug, Clone)]
pub struct World<'m> {
    map: &'m SemanticMap,
    atoms: Vec<GroundedAtom>,
    referents: Vec<ReferentGrounding>,
    theta: f64,
}

impl<'m> World<'m> {
    /// Grounds every referent of `atoms` (in automaton order) with `grounder`.
    ///
    /// # Errors
    /// [`Error::Grounding`] naming the first referent that matches no instance (with the
    /// closest labels, from the grounder), or [`Error::InvalidThreshold`] for a bad θ.
    pub fn new(grounder: &Grounder<'m>, atoms: &[Atom], theta: f64) -> Result<Self, Error> {
        if !(theta.is_finite() && theta > 0.0) {
            return Err(Error::InvalidThreshold { value: theta });
        }
        let mut referents: Vec<ReferentGrounding> = Vec::new();
        let mut resolve = |r: &Referent| -> Result<Vec<usize>, Error> {
            let crd = r.to_string();
            if let Some(known) = referents.iter().find(|g| g.crd == crd) {
                return Ok(known.resolution.indices.clone());
            }
            let resolution = grounder.resolve(r).map_err(|source| Error::Grounding {
                crd: crd.clone(),
                source,
            })?;
            let indices = resolution.indices.clone();
            referents.push(ReferentGrounding { crd, resolution });
            Ok(indices)
        };
        let mut grounded = Vec::with_capacity(atoms.len());
        for atom in atoms {
            grounded.push(match atom {
                Atom::Prop(name) => GroundedAtom::Near {
                    instances: resolve(&Referent {
                        name: name.clone(),
                        constraints: Vec::new(),
                    })?,
                },
                Atom::Skill(skill) => match (skill.skill, skill.args.as_slice()) {
                    (Skill::Near, [r]) => GroundedAtom::Near {
                        instances: resolve(r)?,
                    },
                    (Skill::Pick, [r]) => GroundedAtom::Pick {
                        instances: resolve(r)?,
                    },
                    (Skill::Release, [r, s]) => GroundedAtom::Release {
                        objects: resolve(r)?,
                        places: resolve(s)?,
                    },
                    _ => {
                        return Err(Error::Arity {
                            atom: atom.to_string(),
                        });
                    }
                },
            });
        }
        Ok(Self {
            map: grounder.map(),
            atoms: grounded,
            referents,
            theta,
        })
    }

    /// The semantic map.
    #[must_use]
    pub fn map(&self) -> &'m SemanticMap {
        self.map
    }

    /// The grounded atoms, in automaton order.
    #[must_use]
    pub fn atoms(&self) -> &[GroundedAtom] {
        &self.atoms
    }

    /// Every distinct referent of the formula with its resolution.
    #[must_use]
    pub fn referents(&self) -> &[ReferentGrounding] {
        &self.referents
    }

    /// θ, metres.
    #[must_use]
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// The planar position of an instance, given where objects have been moved to.
    #[must_use]
    pub fn position(&self, instance: usize, carry: &Carry) -> Option<Point2<f64>> {
        if let Some(&(_, p)) = carry.moved.iter().rev().find(|(i, _)| *i == instance) {
            return Some(p);
        }
        self.map
            .instances
            .get(instance)
            .map(|i| Point2::new(i.center.x, i.center.y))
    }

    /// Whether the robot at `pose` is near `instance` (within θ, in the plane).
    #[must_use]
    pub fn is_near(&self, pose: Point2<f64>, instance: usize, carry: &Carry) -> bool {
        if carry.held == Some(instance) {
            return true;
        }
        self.position(instance, carry)
            .is_some_and(|p| (p - pose).norm_squared() <= self.theta * self.theta)
    }

    /// The `near` atoms (and plain propositions) true at `pose`, ascending.
    #[must_use]
    pub fn near_atoms(&self, pose: Point2<f64>, carry: &Carry) -> Vec<usize> {
        self.atoms
            .iter()
            .enumerate()
            .filter(|(_, a)| match a {
                GroundedAtom::Near { instances } => {
                    instances.iter().any(|&i| self.is_near(pose, i, carry))
                }
                _ => false,
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// The discs of every `near` atom's instances, and the atoms that hold everywhere
    /// because the robot carries one of their instances: the input of
    /// [`limp_tpsm::LetterGrid::new`].
    #[must_use]
    pub fn discs(&self, carry: &Carry) -> (Vec<NearDisc>, Vec<usize>) {
        let mut discs = Vec::new();
        let mut always = Vec::new();
        for (k, atom) in self.atoms.iter().enumerate() {
            let GroundedAtom::Near { instances } = atom else {
                continue;
            };
            if instances.iter().any(|&i| carry.held == Some(i)) {
                always.push(k);
                continue;
            }
            for &i in instances {
                if let Some(center) = self.position(i, carry) {
                    discs.push(NearDisc {
                        atom: k,
                        center,
                        radius: self.theta,
                    });
                }
            }
        }
        (discs, always)
    }

    /// The atoms true at the instant the robot picks `instance`: every `pick` atom whose
    /// referent resolved to it.
    #[must_use]
    pub fn pick_event(&self, instance: usize) -> Vec<usize> {
        self.atoms
            .iter()
            .enumerate()
            .filter(|(_, a)| matches!(a, GroundedAtom::Pick { instances } if instances.contains(&instance)))
            .map(|(k, _)| k)
            .collect()
    }

    /// The `release[r, s]` atoms whose `r` resolved to `object` and whose `s` resolved to
    /// `place`.
    #[must_use]
    pub fn release_at(&self, object: usize, place: usize) -> Vec<usize> {
        self.atoms
            .iter()
            .enumerate()
            .filter(|(_, a)| matches!(a, GroundedAtom::Release { objects, places } if objects.contains(&object) && places.contains(&place)))
            .map(|(k, _)| k)
            .collect()
    }

    /// The atoms true at the instant the robot at `pose` releases the held `object`:
    /// every `release[r, s]` whose `r` resolved to `object` and one of whose `s`
    /// instances is near `pose`.
    #[must_use]
    pub fn release_event(&self, object: usize, pose: Point2<f64>, carry: &Carry) -> Vec<usize> {
        self.atoms
            .iter()
            .enumerate()
            .filter(|(_, a)| match a {
                GroundedAtom::Release { objects, places } => {
                    objects.contains(&object)
                        && places
                            .iter()
                            .any(|&s| s != object && self.is_near(pose, s, carry))
                }
                _ => false,
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// The instance id of an index.
    #[must_use]
    pub fn id(&self, instance: usize) -> &str {
        self.map
            .instances
            .get(instance)
            .map_or("", |i| i.id.as_str())
    }

    /// The index of an instance id.
    #[must_use]
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.map.instances.iter().position(|i| i.id == id)
    }
}

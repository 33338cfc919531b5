//! The paper's 13 household tasks and the zero-shot variants: their names (ours and the authors'
//! code keys), the Basic and Gen (one unseen distractor) variants, and each task's goal, the
//! authors' `_end_conditions`, evaluated on a world.

use super::catalogue::{Kind, ability};
use super::world::{ObjId, World};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    InstallingAPrinter,
    OpeningPackages,
    MakingTea,
    MovingBoxesToStorage,
    CleaningACar,
    ThrowingAwayLeftovers,
    PuttingAwayDishes,
    SortingBooks,
    LayingWoodFloors,
    WateringHouseplants,
    CleaningShoes,
    CollectMisplacedItems,
    OrganizingFileCabinet,
    /// Zero-shot: Opening packages with one package (training).
    OpeningPackages1,
    /// Zero-shot: Opening packages with three packages.
    OpeningPackages3,
    /// Zero-shot: Throwing away leftovers with one hamburger (training).
    ThrowingAwayLeftovers1,
    /// Zero-shot: Throwing away leftovers with two hamburgers.
    ThrowingAwayLeftovers2,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    Basic,
    /// Basic plus one distractor object never seen in training.
    Gen,
}

impl Variant {
    pub const ALL: [Variant; 2] = [Variant::Basic, Variant::Gen];
    pub fn name(self) -> &'static str {
        match self {
            Variant::Basic => "basic",
            Variant::Gen => "gen",
        }
    }
    pub fn from_name(s: &str) -> Option<Variant> {
        Variant::ALL.into_iter().find(|v| v.name() == s)
    }
}

impl Task {
    /// The paper's 13 tasks, in Table 2 order (by demo length).
    pub const PAPER: [Task; 13] = [
        Task::InstallingAPrinter,
        Task::OpeningPackages,
        Task::MakingTea,
        Task::MovingBoxesToStorage,
        Task::CleaningACar,
        Task::ThrowingAwayLeftovers,
        Task::PuttingAwayDishes,
        Task::SortingBooks,
        Task::LayingWoodFloors,
        Task::WateringHouseplants,
        Task::CleaningShoes,
        Task::CollectMisplacedItems,
        Task::OrganizingFileCabinet,
    ];
    pub const ALL: [Task; 17] = [
        Task::InstallingAPrinter,
        Task::OpeningPackages,
        Task::MakingTea,
        Task::MovingBoxesToStorage,
        Task::CleaningACar,
        Task::ThrowingAwayLeftovers,
        Task::PuttingAwayDishes,
        Task::SortingBooks,
        Task::LayingWoodFloors,
        Task::WateringHouseplants,
        Task::CleaningShoes,
        Task::CollectMisplacedItems,
        Task::OrganizingFileCabinet,
        Task::OpeningPackages1,
        Task::OpeningPackages3,
        Task::ThrowingAwayLeftovers1,
        Task::ThrowingAwayLeftovers2,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Task::InstallingAPrinter => "installing-a-printer",
            Task::OpeningPackages => "opening-packages",
            Task::MakingTea => "making-tea",
            Task::MovingBoxesToStorage => "moving-boxes-to-storage",
            Task::CleaningACar => "cleaning-a-car",
            Task::ThrowingAwayLeftovers => "throwing-away-leftovers",
            Task::PuttingAwayDishes => "putting-away-dishes",
            Task::SortingBooks => "sorting-books",
            Task::LayingWoodFloors => "laying-wood-floors",
            Task::WateringHouseplants => "watering-houseplants",
            Task::CleaningShoes => "cleaning-shoes",
            Task::CollectMisplacedItems => "collect-misplaced-items",
            Task::OrganizingFileCabinet => "organizing-file-cabinet",
            Task::OpeningPackages1 => "opening-packages1",
            Task::OpeningPackages3 => "opening-packages3",
            Task::ThrowingAwayLeftovers1 => "throwing-away-leftovers1",
            Task::ThrowingAwayLeftovers2 => "throwing-away-leftovers2",
        }
    }
    pub fn from_name(s: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.name() == s)
    }
    /// The authors' task key (`minibehavior_v2023.py`), as the reference traces name it.
    pub fn code_key(self) -> &'static str {
        match self {
            Task::InstallingAPrinter => "install-a-printer",
            Task::OpeningPackages => "opening_packages",
            Task::MakingTea => "MakingTea",
            Task::MovingBoxesToStorage => "MovingBoxesToStorage",
            Task::CleaningACar => "CleaningACar",
            Task::ThrowingAwayLeftovers => "Throwing_away_leftovers",
            Task::PuttingAwayDishes => "PuttingAwayDishesAfterCleaning",
            Task::SortingBooks => "SortingBooks",
            Task::LayingWoodFloors => "LayingWoodFloors",
            Task::WateringHouseplants => "WateringHouseplants",
            Task::CleaningShoes => "CleaningShoes",
            Task::CollectMisplacedItems => "CollectMisplacedItems",
            Task::OrganizingFileCabinet => "OrganizingFileCabinet",
            Task::OpeningPackages1 => "opening_packages1",
            Task::OpeningPackages3 => "opening_packages3",
            Task::ThrowingAwayLeftovers1 => "Throwing_away_leftovers1",
            Task::ThrowingAwayLeftovers2 => "Throwing_away_leftovers2",
        }
    }
    pub fn from_code_key(s: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.code_key() == s)
    }
    /// The average expert demo length of the paper's Table 2.
    pub fn paper_length(self) -> Option<f64> {
        Some(match self {
            Task::InstallingAPrinter => 10.0,
            Task::OpeningPackages => 19.0,
            Task::MakingTea => 36.0,
            Task::MovingBoxesToStorage => 38.0,
            Task::CleaningACar => 45.0,
            Task::ThrowingAwayLeftovers => 46.0,
            Task::PuttingAwayDishes => 65.0,
            Task::SortingBooks => 66.0,
            Task::LayingWoodFloors => 68.0,
            Task::WateringHouseplants => 68.0,
            Task::CleaningShoes => 78.0,
            Task::CollectMisplacedItems => 86.0,
            Task::OrganizingFileCabinet => 106.0,
            _ => return None,
        })
    }
    /// The Gen variant's distractor.
    pub fn distractor(self) -> Kind {
        match self {
            Task::MakingTea => Kind::Apple,
            Task::CleaningACar => Kind::Towel,
            Task::PuttingAwayDishes => Kind::Hamburger,
            Task::SortingBooks => Kind::Marker,
            Task::LayingWoodFloors | Task::CollectMisplacedItems => Kind::Rag,
            Task::WateringHouseplants => Kind::Teapot,
            Task::CleaningShoes => Kind::Sock,
            Task::OrganizingFileCabinet => Kind::Book,
            _ => Kind::Basket,
        }
    }
}

/// The objects of one kind, in instance order.
pub fn of(w: &World, kind: Kind) -> impl Iterator<Item = ObjId> + '_ {
    (0..w.objects.len() as ObjId).filter(move |&i| w.objects[i as usize].kind == kind)
}

fn first(w: &World, kind: Kind) -> Option<ObjId> {
    of(w, kind).next()
}

/// The task's goal (`_end_conditions()[0]`) in `w`.
pub fn success(task: Task, w: &World) -> bool {
    let st = |id: ObjId, a: u8| w.objects[id as usize].get(a);
    let carried = |id: ObjId| w.objects[id as usize].carried();
    let all_inside = |kind: Kind, container: Kind| {
        let c = first(w, container);
        of(w, kind).all(|o| c.is_some_and(|c| w.inside(o, c)))
    };
    let on_top_of = |o: Option<ObjId>, t: Option<ObjId>| match (o, t) {
        (Some(o), Some(t)) => w.on_top(o, t),
        _ => false,
    };
    match task {
        Task::InstallingAPrinter => first(w, Kind::Printer).is_some_and(|p| {
            on_top_of(Some(p), first(w, Kind::Table)) && st(p, ability::TOGGLED_ON)
        }),
        Task::OpeningPackages | Task::OpeningPackages1 | Task::OpeningPackages3 => {
            of(w, Kind::Package).all(|p| st(p, ability::OPEN))
        }
        Task::MakingTea => {
            let (teapot, bag) = (first(w, Kind::Teapot), first(w, Kind::TeaBag));
            let stove = first(w, Kind::Stove);
            first(w, Kind::Lemon).is_some_and(|l| st(l, ability::SLICED))
                && on_top_of(teapot, stove)
                && matches!((bag, teapot), (Some(b), Some(t)) if w.at_same_location(b, t))
                && stove.is_some_and(|s| st(s, ability::TOGGLED_ON))
        }
        Task::MovingBoxesToStorage => {
            let c: Vec<ObjId> = of(w, Kind::Carton).collect();
            c.len() == 2
                && ((!carried(c[0]) && w.on_top(c[1], c[0]))
                    || (!carried(c[1]) && w.on_top(c[0], c[1])))
        }
        Task::CleaningACar => {
            first(w, Kind::Car).is_some_and(|c| !st(c, ability::DUSTY))
                && all_inside(Kind::Soap, Kind::Bucket)
                && first(w, Kind::Rag)
                    .is_some_and(|r| first(w, Kind::Bucket).is_some_and(|b| w.inside(r, b)))
        }
        Task::ThrowingAwayLeftovers
        | Task::ThrowingAwayLeftovers1
        | Task::ThrowingAwayLeftovers2 => all_inside(Kind::Hamburger, Kind::Ashcan),
        Task::PuttingAwayDishes => all_inside(Kind::Plate, Kind::Cabinet),
        Task::SortingBooks => {
            let shelf = first(w, Kind::Shelf);
            of(w, Kind::Book)
                .chain(of(w, Kind::Hardback))
                .all(|b| on_top_of(Some(b), shelf))
        }
        Task::LayingWoodFloors => {
            let p: Vec<ObjId> = of(w, Kind::Plywood).collect();
            p.iter().all(|&a| !carried(a))
                && p.iter()
                    .all(|&a| p.iter().any(|&b| a != b && w.next_to(a, b)))
        }
        Task::WateringHouseplants => of(w, Kind::PotPlant).all(|p| st(p, ability::SOAKED)),
        Task::CleaningShoes => {
            of(w, Kind::Shoe).all(|s| !st(s, ability::STAINED) && !st(s, ability::DUSTY))
                && of(w, Kind::Towel).all(|t| !carried(t))
        }
        Task::CollectMisplacedItems => {
            let table = first(w, Kind::Table);
            [Kind::GymShoe, Kind::Necklace, Kind::Notebook, Kind::Sock]
                .into_iter()
                .flat_map(|k| of(w, k))
                .all(|o| on_top_of(Some(o), table))
        }
        Task::OrganizingFileCabinet => {
            on_top_of(first(w, Kind::Marker), first(w, Kind::Table))
                && all_inside(Kind::Document, Kind::Cabinet)
                && all_inside(Kind::Folder, Kind::Cabinet)
        }
    }
}

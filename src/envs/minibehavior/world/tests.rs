//! The rules one by one: each action's preconditions and effects, each automatic state update.

use super::*;

/// An 8×8 room (interior 1..=6) with the agent at (1, 1) facing east, at (2, 1).
fn room() -> World {
    let mut w = World::new(
        8,
        8,
        vec![Room {
            top: [0, 0],
            size: [8, 8],
        }],
    );
    w.agent = [1, 1];
    w.dir = 0;
    w
}

fn with(w: &mut World, kind: Kind, p: Pos, level: usize) -> ObjId {
    let id = w.add(kind);
    w.put(id, p, level);
    id
}

#[test]
fn turning_and_walking() {
    let mut w = room();
    assert!(w.step(Action::Left).effective);
    assert_eq!(w.dir, 3);
    w.step(Action::Right);
    w.step(Action::Right);
    assert_eq!(w.dir, 1);
    assert!(w.step(Action::Forward).effective);
    assert_eq!(w.agent, [1, 2]);
    // Walls, furniture and objects block; a bed does not.
    w.dir = 2;
    assert!(!w.step(Action::Forward).effective);
    let mut w = room();
    with(&mut w, Kind::Plate, [2, 1], 0);
    assert!(!w.step(Action::Forward).effective && w.agent == [1, 1]);
    let mut w = room();
    with(&mut w, Kind::Bed, [2, 1], 0);
    assert!(w.step(Action::Forward).effective && w.agent == [2, 1]);
    let mut w = room();
    w.put_door([2, 1]);
    assert!(w.step(Action::Forward).effective);
}

#[test]
fn pickup_takes_the_layer_asked_and_shifts_the_stack_down() {
    let mut w = room();
    let counter = with(&mut w, Kind::Countertop, [2, 1], 0);
    let plate = with(&mut w, Kind::Plate, [2, 1], 1);
    let burger = with(&mut w, Kind::Hamburger, [2, 1], 2);
    assert!(
        !w.step(Action::Pickup(0)).effective,
        "layer 0 holds only the countertop"
    );
    assert!(w.step(Action::Pickup(1)).effective);
    assert_eq!(w.carrying, Some(plate));
    assert!(w.objects[plate as usize].carried());
    // The hamburger fell to layer 1, onto the countertop.
    assert_eq!(w.level(burger), Some(1));
    assert!(w.on_top(burger, counter));
    // Capacity one.
    assert!(!w.step(Action::Pickup(1)).effective);
}

#[test]
fn drop_needs_a_free_layer_with_something_under_it() {
    let mut w = room();
    let table = with(&mut w, Kind::Table, [2, 1], 0);
    let book = with(&mut w, Kind::Book, [1, 4], 0);
    w.carrying = Some(book);
    w.objects[book as usize].pos = CARRIED;
    w.cell_mut([1, 4])[0].object = Slot::Empty;
    assert_eq!(
        w.drop_levels([2, 1]),
        vec![0, 2],
        "under the table, or on it"
    );
    assert!(
        !w.step(Action::Drop(1)).effective,
        "layer 1 is the table itself"
    );
    assert!(w.step(Action::Drop(2)).effective);
    assert!(w.on_top(book, table));
    assert_eq!(w.carrying, None);
    assert!(!w.step(Action::Drop(0)).effective, "nothing carried");
}

#[test]
fn drop_in_fills_an_open_container_bottom_up_and_sets_inside() {
    let mut w = room();
    let cab = with(&mut w, Kind::Cabinet, [2, 1], 0);
    let plate = w.add(Kind::Plate);
    w.carrying = Some(plate);
    assert!(!w.step(Action::DropIn).effective, "closed");
    assert!(w.step(Action::Open).effective && w.objects[cab as usize].get(ability::OPEN));
    assert_eq!(w.drop_in_levels([2, 1]), vec![0]);
    assert!(w.step(Action::DropIn).effective);
    assert!(w.inside(plate, cab) && w.level(plate) == Some(0));
    assert_eq!(w.drop_in_levels([2, 1]), vec![1]);
    // A closed container hides what is inside it.
    w.step(Action::Close);
    assert!(!w.in_reach(plate));
    // Picking up clears the pointer.
    w.step(Action::Open);
    assert!(w.step(Action::Pickup(0)).effective);
    assert_eq!(w.objects[plate as usize].inside_of, None);
    // Not into a plain object, nor into furniture that holds nothing.
    let mut w = room();
    with(&mut w, Kind::Table, [2, 1], 0);
    let b = w.add(Kind::Book);
    w.carrying = Some(b);
    assert!(!w.step(Action::DropIn).effective);
}

#[test]
fn toggle_and_open_act_on_the_first_object_that_accepts_them() {
    let mut w = room();
    let table = with(&mut w, Kind::Table, [2, 1], 0);
    let printer = with(&mut w, Kind::Printer, [2, 1], 2);
    assert!(w.on_top(printer, table));
    assert!(w.step(Action::Toggle).effective);
    assert!(w.objects[printer as usize].get(ability::TOGGLED_ON));
    assert!(w.step(Action::Toggle).effective);
    assert!(!w.objects[printer as usize].get(ability::TOGGLED_ON));
    assert!(
        !w.step(Action::Open).effective,
        "neither a table nor a printer opens"
    );
    let mut w = room();
    let pkg = with(&mut w, Kind::Package, [2, 1], 0);
    assert!(w.step(Action::Open).effective && w.objects[pkg as usize].get(ability::OPEN));
    assert!(w.step(Action::Close).effective && !w.objects[pkg as usize].get(ability::OPEN));
}

#[test]
fn slicing_needs_a_knife_and_cooking_never_happens() {
    let mut w = room();
    let lemon = with(&mut w, Kind::Lemon, [2, 1], 0);
    assert!(!w.step(Action::Slice).effective);
    let knife = w.add(Kind::Knife);
    w.carrying = Some(knife);
    assert!(w.step(Action::Slice).effective);
    assert!(w.objects[lemon as usize].get(ability::SLICED));
    assert!(!w.step(Action::Cook).effective);
}

#[test]
fn a_cleaning_tool_cleans_dust_at_once_and_stains_once_soaked_by_a_running_sink() {
    let mut w = room();
    let car = with(&mut w, Kind::Car, [2, 2], 0);
    w.objects[car as usize].set(ability::DUSTY, true);
    let shoe = with(&mut w, Kind::Shoe, [1, 4], 0);
    w.objects[shoe as usize].set(ability::STAINED, true);
    let sink = with(&mut w, Kind::Sink, [3, 4], 0);
    let rag = with(&mut w, Kind::Rag, [2, 3], 2);
    w.update_states();
    assert!(
        !w.objects[car as usize].get(ability::DUSTY),
        "a rag in the car's cell"
    );
    // A dry rag with the stained shoe does nothing; soaked in a running sink it cleans it.
    w.cell_mut([2, 3])[2].object = Slot::Empty;
    w.put(rag, [1, 4], 1);
    w.update_states();
    assert!(w.objects[shoe as usize].get(ability::STAINED));
    w.objects[sink as usize].set(ability::TOGGLED_ON, true);
    w.cell_mut([1, 4])[1].object = Slot::Empty;
    w.put(rag, [3, 4], 0);
    w.update_states();
    assert!(w.objects[rag as usize].get(ability::SOAKED));
    w.cell_mut([3, 4])[0].object = Slot::Empty;
    w.put(rag, [1, 4], 1);
    w.update_states();
    assert!(!w.objects[shoe as usize].get(ability::STAINED));
    // Soaking does not wear off.
    assert!(w.objects[rag as usize].get(ability::SOAKED));
}

#[test]
fn relations_read_slots_pointers_and_boxes() {
    let mut w = room();
    let fridge = with(&mut w, Kind::ElectricRefrigerator, [2, 1], 0);
    let lemon = with(&mut w, Kind::Lemon, [2, 1], 1);
    w.objects[lemon as usize].inside_of = Some(fridge);
    w.update_states();
    // The authors' quirk: furniture is on top of what is in its top-left cell below its top.
    assert!(w.on_top(fridge, lemon) && !w.on_top(lemon, fridge));
    assert!(w.inside(lemon, fridge) && w.objects[lemon as usize].get(ability::FROZEN));
    assert!(w.at_same_location(lemon, fridge));
    let a = with(&mut w, Kind::Plywood, [1, 4], 0);
    let b = with(&mut w, Kind::Plywood, [2, 4], 0);
    let c = with(&mut w, Kind::Plywood, [4, 4], 0);
    assert!(w.next_to(a, b) && w.next_to(b, a) && !w.next_to(a, c) && !w.next_to(a, a));
    // The fridge (2×3 from (2, 1)) borders (4, 1..=3) and (2..=3, 4).
    assert!(w.next_to(fridge, b) && !w.next_to(fridge, a));
}

//! The fused networks against burn's: the same weights, the same batch, the same loss and the same
//! gradient for every parameter (burn's autodiff is the reference).

use super::*;
use crate::nn::policy::{BehaviourNetConfig, SceneBatch};
use burn::nn::loss::CrossEntropyLossConfig;
use rand::{RngExt, SeedableRng};

/// The baselines' shape (with goal tokens); the modules' drops the vocabulary (`with_n_tokens(0)`),
/// as modules over named actions have none.
fn config() -> BehaviourNetConfig {
    BehaviourNetConfig::new(6, 5, 4).with_n_tokens(9)
}

/// A random batch of `windows` windows of `t` states, 5 objects and 2 bound ones each.
fn batch(windows: usize, t: usize, seed: u64) -> Batch {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let rows = windows * t;
    let (n, k) = (5, 2);
    let mut f = |len: usize| -> Vec<f32> {
        (0..len)
            .map(|_| rng.random_range(0..8) as f32 - 1.0)
            .collect()
    };
    let robot = f(rows * 6);
    let items = f(rows * n * 5);
    let bound = f(rows * k * 5);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 1);
    Batch {
        windows,
        t,
        robot,
        items,
        n,
        bound,
        k,
        goal: (0..rows * 2).map(|_| rng.random_range(1..10)).collect(),
        goal_width: 2,
        prev: {
            let mut v = Vec::new();
            for _ in 0..windows {
                v.push(0);
                for _ in 1..t {
                    v.push(rng.random_range(1..5usize));
                }
            }
            v
        },
        target: (0..windows).map(|_| rng.random_range(0..4)).collect(),
    }
}

/// The batch as burn tensors, for the reference networks.
struct Tensors {
    scene: SceneBatch,
    bound: Tensor<3>,
    goal: Tensor<2, Int>,
    prev: Tensor<2, Int>,
    target: Tensor<1, Int>,
}

fn tensors(b: &Batch, device: &Device) -> Tensors {
    let rows = b.rows();
    let ints = |v: &[usize], shape: [usize; 2]| {
        Tensor::<2, Int>::from_data(
            TensorData::new(v.iter().map(|&x| x as i64).collect::<Vec<_>>(), shape),
            device,
        )
    };
    Tensors {
        scene: crate::nn::policy::scene_batch(b.robot.clone(), b.items.clone(), rows, b.n, device),
        bound: crate::nn::cube(b.bound.clone(), rows, b.k, 5, device),
        goal: ints(&b.goal, [rows, b.goal_width]),
        prev: ints(&b.prev, [b.windows, b.t]),
        target: Tensor::from_data(
            TensorData::new(
                b.target.iter().map(|&x| x as i64).collect::<Vec<_>>(),
                [b.windows],
            ),
            device,
        ),
    }
}

/// Every float parameter's gradient, in visiting order.
fn grads_of<M: burn::module::Module>(m: &M, grads: &burn::tensor::Gradients) -> Params {
    struct G<'a>(&'a burn::tensor::Gradients, Params);
    impl ModuleVisitor for G<'_> {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            let t = p.val();
            self.1.shapes.push(t.dims().to_vec());
            self.1.values.push(
                t.grad(self.0)
                    .map(crate::nn::to_vec)
                    .unwrap_or_else(|| vec![0.0; t.dims().iter().product()]),
            );
        }
    }
    let mut v = G(grads, Params::default());
    m.visit(&mut v);
    v.1
}

fn check<M: burn::module::Module>(
    kind: NetKind,
    net: M,
    t: usize,
    logits: impl Fn(&M, Tensors) -> Tensor<2>,
) {
    let device = crate::nn::device();
    let b = batch(7, t, 3);
    let params = Params::of(&net);
    let x = tensors(&b, &device);
    let target = x.target.clone();
    let loss = CrossEntropyLossConfig::new()
        .init(&device)
        .forward(logits(&net, x), target);
    let want_loss = crate::nn::to_vec(loss.clone())[0];
    let want = grads_of(&net, &loss.backward());
    let fused = FusedNet::new(kind, &config(), &params.shapes).expect("the layout matches");
    let mut g = params.zeros_like();
    let got_loss = fused.loss_and_grads(&params, &mut g, &b, &mut Caches::default());
    assert!(
        (want_loss - got_loss).abs() < 1e-4,
        "{kind:?}: loss {want_loss} (burn) vs {got_loss}"
    );
    let scale = want
        .values
        .iter()
        .flatten()
        .fold(0f32, |m, v| m.max(v.abs()));
    for (i, (w, f)) in want.values.iter().zip(&g.values).enumerate() {
        for (j, (a, b)) in w.iter().zip(f).enumerate() {
            assert!(
                (a - b).abs() <= 1e-3 * scale.max(1e-3),
                "{kind:?}: parameter {i} {:?} [{j}]: {a} (burn) vs {b}",
                want.shapes[i]
            );
        }
    }
}

#[test]
fn the_fused_bc_network_has_burn_s_loss_and_gradients() {
    let device = crate::nn::device();
    crate::nn::seed(&device, 5);
    check(NetKind::Bc, config().init_bc(&device), 1, |n, x| {
        n.forward(x.scene, x.goal)
    });
}

#[test]
fn the_fused_module_network_has_burn_s_loss_and_gradients() {
    let device = crate::nn::device();
    crate::nn::seed(&device, 6);
    check(
        NetKind::Module,
        config().with_n_tokens(0).init_module(&device),
        1,
        |n, x| n.forward(x.scene, x.bound, x.goal),
    );
}

#[test]
fn the_fused_dt_networks_have_burn_s_loss_and_gradients_for_windows_of_one_and_two() {
    let device = crate::nn::device();
    for t in [1, 2] {
        crate::nn::seed(&device, 7);
        check(NetKind::Dt, config().init_dt(&device), t, |n, x| {
            n.forward(x.scene, x.goal, x.prev)
        });
        crate::nn::seed(&device, 8);
        check(
            NetKind::ModuleDt,
            config().with_n_tokens(0).init_module_dt(&device),
            t,
            |n, x| n.forward(x.scene, x.bound, x.goal, x.prev),
        );
    }
}

#[test]
fn parameters_written_back_are_read_again_unchanged() {
    let device = crate::nn::device();
    let net = config().with_n_tokens(0).init_module(&device);
    let mut p = Params::of(&net);
    for v in &mut p.values {
        for (i, x) in v.iter_mut().enumerate() {
            *x = i as f32 * 0.5;
        }
    }
    let back = Params::of(&p.write(net));
    assert_eq!(back.values, p.values);
    assert!(FusedNet::new(NetKind::Bc, &config(), &back.shapes).is_none());
}

/// A few fused steps of `kind` from `net`'s weights: the parameters after them.
fn train_steps(kind: NetKind, params: &Params, steps: usize) -> Params {
    let net = FusedNet::new(kind, &config(), &params.shapes).unwrap();
    let mut p = params.clone();
    let mut g = p.zeros_like();
    let mut opt = AdamW::new(&p, 5e-4);
    let mut c = Caches::default();
    for s in 0..steps {
        g.fill_zero();
        net.loss_and_grads(&p, &mut g, &batch(6, 2, s as u64), &mut c);
        opt.step(1e-3, &mut p, &g);
    }
    p
}

#[test]
fn fused_fits_are_the_same_bit_for_bit_on_any_thread() {
    let device = crate::nn::device();
    crate::nn::seed(&device, 9);
    let params = Params::of(&config().with_n_tokens(0).init_module_dt(&device));
    let here = train_steps(NetKind::ModuleDt, &params, 4);
    let p2 = params.clone();
    let there = std::thread::spawn(move || train_steps(NetKind::ModuleDt, &p2, 4))
        .join()
        .unwrap();
    assert_eq!(here.values, there.values);
    assert_ne!(here.values, params.values, "the steps changed the weights");
}

#[test]
fn the_fused_adamw_steps_as_burn_s_does() {
    use burn::optim::{AdamWConfig, GradientsParams};
    let device = crate::nn::device();
    crate::nn::seed(&device, 10);
    let mut lin = burn::nn::LinearConfig::new(3, 2).init(&device);
    let x = crate::nn::matrix(vec![0.5, -1.0, 2.0, 1.5, 0.25, -0.75], 2, 3, &device);
    let mut params = Params::of(&lin);
    let mut ours = AdamW::new(&params, 5e-4);
    let mut theirs = AdamWConfig::new().with_weight_decay(5e-4).init();
    for _ in 0..5 {
        // Loss: the sum of squares of the outputs; its gradients from burn, applied by both.
        let y = lin.forward(x.clone());
        let grads = (y.clone() * y).sum().backward();
        let g = grads_of(&lin, &grads);
        ours.step(1e-2, &mut params, &g);
        let gp = GradientsParams::from_grads(grads, &lin);
        lin = theirs.step(1e-2, lin, gp);
        let want = Params::of(&lin);
        for (a, b) in want
            .values
            .iter()
            .flatten()
            .zip(params.values.iter().flatten())
        {
            assert!((a - b).abs() < 1e-6, "{a} (burn) vs {b}");
        }
    }
}

/// `kind` frozen from `net` (trained weights as a policy holds them, without autodiff) against
/// burn's forward pass on one window of `t` states, as a policy acts.
fn check_frozen<M: burn::module::Module>(
    kind: NetKind,
    c: &BehaviourNetConfig,
    net: M,
    t: usize,
    logits: impl Fn(&M, Tensors) -> Tensor<2>,
) {
    let device = crate::nn::device();
    let b = batch(1, t, 11 + t as u64);
    let want = crate::nn::to_vec(logits(&net, tensors(&b, &device)));
    let mut frozen = Frozen::of(&net, kind, c).expect("the layout matches");
    let got = frozen.logits(&b).to_vec();
    assert_eq!(want.len(), got.len(), "{kind:?}");
    for (a, g) in want.iter().zip(&got) {
        assert!(
            (a - g).abs() < 1e-4,
            "{kind:?}, t = {t}: {want:?} (burn) vs {got:?}"
        );
    }
    // Its scratch kept between calls changes nothing.
    assert_eq!(frozen.logits(&b), got.as_slice());
}

#[test]
fn a_frozen_network_acts_as_burn_s_forward_pass() {
    let device = crate::nn::device();
    crate::nn::seed(&device, 12);
    let c = config();
    let m = config().with_n_tokens(0);
    check_frozen(NetKind::Bc, &c, c.init_bc(&device), 1, |n, x| {
        n.forward(x.scene, x.goal)
    });
    check_frozen(NetKind::Module, &m, m.init_module(&device), 1, |n, x| {
        n.forward(x.scene, x.bound, x.goal)
    });
    for t in [1, 2] {
        check_frozen(NetKind::Dt, &c, c.init_dt(&device), t, |n, x| {
            n.forward(x.scene, x.goal, x.prev)
        });
        check_frozen(
            NetKind::ModuleDt,
            &m,
            m.init_module_dt(&device),
            t,
            |n, x| n.forward(x.scene, x.bound, x.goal, x.prev),
        );
    }
    // A head that regresses numbers has no fused layers: burn acts.
    let r = config().with_action_values(4);
    assert!(Frozen::of(&r.init_bc(&device), NetKind::Bc, &r).is_none());
}

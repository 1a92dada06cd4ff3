//! Splits a training step's time into forward, backward and Adam (a development aid).

use std::time::Instant;

use candle_core::{DType, Device, Tensor};
use stage_model::config::ModelConfig;
use stage_model::data::batch::SeqBatch;
use stage_model::layers::Mode;
use stage_model::losses::sequence_loss;
use stage_model::network::Network;
use stage_model::optim::Adam;
use stage_model::params::TrainParams;

fn main() {
    stage_model::tune_process();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points: usize = args.first().and_then(|p| p.parse().ok()).unwrap_or(256);
    let share: usize = args.get(1).and_then(|p| p.parse().ok()).unwrap_or(1);
    let cfg = ModelConfig::from_params(&TrainParams { points, ..TrainParams::default() });
    let net = Network::init(&cfg, 0, DType::F32, &Device::Cpu).unwrap();
    let mut adam = Adam::new(net.store.trainable()).unwrap();
    let dev = Device::Cpu;
    let b = SeqBatch {
        clouds: Tensor::randn(0f32, 1.0, (64 / share, points, 3), &dev).unwrap(),
        owner: Tensor::from_vec((0..64u32).map(|r| r / share as u32).collect::<Vec<_>>(), 64, &dev).unwrap(),
        vel: Tensor::randn(0f32, 1.0, (15, 64, 3), &dev).unwrap(),
        delta: Tensor::randn(0f32, 0.1, (15, 64, 6), &dev).unwrap(),
        sim_ids: (0..64).collect(),
    };
    let mut last_cpu = 0.0;
    for _ in 0..6 {
        let t0 = Instant::now();
        let shape = net.shape(&b.clouds, Mode::Train { bn_decay: 0.9 }).unwrap();
        let t1 = Instant::now();
        let loss = sequence_loss(&net, &b, Mode::Train { bn_decay: 0.9 }, 0.0).unwrap();
        let t2 = Instant::now();
        let g = loss.backward().unwrap();
        let t3 = Instant::now();
        adam.step(&g, 1e-4).unwrap();
        let t4 = Instant::now();
        drop((shape, g));
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        let faults = unsafe {
            let mut u: libc::rusage = std::mem::zeroed();
            libc::getrusage(libc::RUSAGE_SELF, &mut u);
            let cpu = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
            (u.ru_minflt, cpu(u.ru_utime) + cpu(u.ru_stime))
        };
        print!("faults {} cpu {:.0} ms (+{:.0}) | ", faults.0, faults.1, faults.1 - last_cpu);
        last_cpu = faults.1;
        println!("encoder fwd {:.0} | full fwd {:.0} | backward {:.0} | adam {:.0} ms", ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4));
    }
}

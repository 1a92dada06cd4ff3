//! Training-step and rollout benchmark (placeholder until filled in).

pub fn bench_train(_variant: Option<&str>, _points: Option<usize>, _threads: Option<usize>) -> String {
    String::new()
}

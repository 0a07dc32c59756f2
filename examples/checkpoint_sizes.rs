//! The encoded size of each part of a checkpoint (docs/resume.md, "Cost"), before deflating:
//! `cargo run --release --example checkpoint_sizes -- OUT_DIR` for the `.station-checkpoint` in
//! OUT_DIR, and the file's own size.

use serde::Serialize;

fn size<T: Serialize>(v: &T) -> usize {
    postcard::to_allocvec(v).map_or(0, |b| b.len())
}

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: checkpoint_sizes OUT_DIR");
        std::process::exit(2);
    };
    let cp = match contact_station::checkpoint::read(dir.as_ref()) {
        Ok(Some(cp)) => cp,
        Ok(None) => {
            eprintln!("{dir} holds no checkpoint");
            std::process::exit(2);
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let s = &cp.sim;
    let file = std::path::Path::new(&dir).join(contact_station::checkpoint::CHECKPOINT_FILE);
    println!("operations done         {}", cp.header.ops_done);
    println!(
        "the file                {}",
        std::fs::metadata(&file).map_or(0, |m| m.len())
    );
    println!("firmware position       {}", size(&s.firmware.position));
    println!("firmware session        {}", size(&s.firmware.session));
    println!("firmware's raw stores   {}", size(&s.firmware.stores));
    println!("rig                     {}", size(&s.rig));
    println!("recorder                {}", size(&s.recorder));
    println!("recorder driver         {}", size(&s.driver));
    println!("runner                  {}", size(&s.runner));
    println!(
        "bus, board, outputs     {}",
        size(&s.bus) + size(&s.board) + size(&s.outputs)
    );
    println!("tally (plot points ...) {}", size(&cp.tally));
}

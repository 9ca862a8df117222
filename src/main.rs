fn main() {
    eprintln!("pmb: the command-line interface is being written");
    std::process::exit(2);
}

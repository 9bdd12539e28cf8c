mod plot;
mod print;
mod scene;
mod util;

mod plot;
mod print;
mod scene;
mod stability;
mod util;

//! Reading input files safely: only regular files, with a size limit, line by line with a
//! bounded line length — so a device file, a huge file or a file without newlines cannot
//! make glint hang or exhaust memory.

pub mod commit;
pub mod read;

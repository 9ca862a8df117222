// Forty factors `(x^2 + p_i)`: once 45.8 MB of expansion in 51 s and rustc out of memory
// (issue 15); now refused at the path, naming the graph limit and the size measured when
// building stopped.
pmb_macros::family! {
    pub Forty {
        path: y = a*(x^2 + p0)*(x^2 + p1)*(x^2 + p2)*(x^2 + p3)*(x^2 + p4)
            *(x^2 + p5)*(x^2 + p6)*(x^2 + p7)*(x^2 + p8)*(x^2 + p9)
            *(x^2 + p10)*(x^2 + p11)*(x^2 + p12)*(x^2 + p13)*(x^2 + p14)
            *(x^2 + p15)*(x^2 + p16)*(x^2 + p17)*(x^2 + p18)*(x^2 + p19)
            *(x^2 + p20)*(x^2 + p21)*(x^2 + p22)*(x^2 + p23)*(x^2 + p24)
            *(x^2 + p25)*(x^2 + p26)*(x^2 + p27)*(x^2 + p28)*(x^2 + p29)
            *(x^2 + p30)*(x^2 + p31)*(x^2 + p32)*(x^2 + p33)*(x^2 + p34)
            *(x^2 + p35)*(x^2 + p36)*(x^2 + p37)*(x^2 + p38)*(x^2 + p39)
            + b,
        unknowns: a, b,
        params: p0 = 1.0, p1 = 1.0, p2 = 1.0, p3 = 1.0, p4 = 1.0, p5 = 1.0, p6 = 1.0, p7 = 1.0, p8 = 1.0, p9 = 1.0,
                p10 = 1.0, p11 = 1.0, p12 = 1.0, p13 = 1.0, p14 = 1.0, p15 = 1.0, p16 = 1.0, p17 = 1.0, p18 = 1.0, p19 = 1.0,
                p20 = 1.0, p21 = 1.0, p22 = 1.0, p23 = 1.0, p24 = 1.0, p25 = 1.0, p26 = 1.0, p27 = 1.0, p28 = 1.0, p29 = 1.0,
                p30 = 1.0, p31 = 1.0, p32 = 1.0, p33 = 1.0, p34 = 1.0, p35 = 1.0, p36 = 1.0, p37 = 1.0, p38 = 1.0, p39 = 1.0,
        fit: position, velocity,
    }
}

fn main() {}

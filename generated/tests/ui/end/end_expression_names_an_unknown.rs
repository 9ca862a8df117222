pmb_macros::family! {
    pub Quintic {
        path: y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0,
        unknowns: c5, c4, c3, c2, c1, c0,
        params: theta1 = 0.3,
        fit: position, velocity, acceleration,
             y(sqrt(x0^2 + y0^2)*sin(theta1)) = sqrt(x0^2 + y0^2)*cos(theta1),
             dy(sqrt(x0^2 + y0^2)*sin(theta1)) = 0,
             d2y(sqrt(x0^2 + y0^2)*sin(theta1)) = 0,
        end: x = c0*sin(theta1) + dy(x0),
    }
}

fn main() {}

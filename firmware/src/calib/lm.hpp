#pragma once
// Internal: a small dense Levenberg-Marquardt solver shared by the DLT fit and the
// refinement. Included only by calib/*.cpp (it pulls in Eigen).
#include <Eigen/Dense>
#include <functional>

namespace mocapi::fw::lm {

// Evaluates the residual vector r(x) and, when J is non-null, its Jacobian dr/dx.
// Returns false when x is infeasible (e.g. a point behind a camera).
using Function = std::function<bool(const Eigen::VectorXd &x, Eigen::VectorXd *r, Eigen::MatrixXd *J)>;

struct Result {
	bool ok = false;       // the start point evaluated
	int iterations = 0;
	double startCost = 0;  // sum of squared residuals at the start
	double cost = 0;       // ... at the end
};

// Minimises |r(x)|^2 from *x. Columns of J are scaled to unit norm before damping
// (Marquardt), so parameters of very different magnitude (DLT L4 ~ 1e2, L9 ~ 1e-4)
// are handled alike.
inline Result minimise(const Function &f, Eigen::VectorXd *x, int maxIterations = 100)
{
	Result res;
	Eigen::VectorXd r, rNew;
	Eigen::MatrixXd J;
	if (!f(*x, &r, &J))
		return res;
	res.ok = true;
	res.startCost = res.cost = r.squaredNorm();
	double lambda = 1e-3;
	const Eigen::Index n = x->size();
	for (int it = 0; it < maxIterations; ++it) {
		res.iterations = it + 1;
		Eigen::VectorXd d(n);
		for (Eigen::Index j = 0; j < n; ++j) {
			const double c = J.col(j).norm();
			d(j) = c > 0 ? c : 1.0;
		}
		const Eigen::MatrixXd Js = J * d.cwiseInverse().asDiagonal();
		const Eigen::MatrixXd A = Js.transpose() * Js;
		const Eigen::VectorXd g = Js.transpose() * r;
		bool improved = false;
		for (int tries = 0; tries < 12; ++tries) {
			Eigen::MatrixXd M = A;
			M.diagonal().array() += lambda;
			const Eigen::VectorXd stepScaled = M.ldlt().solve(-g);
			const Eigen::VectorXd step = stepScaled.cwiseQuotient(d);
			const Eigen::VectorXd xNew = *x + step;
			if (step.allFinite() && f(xNew, &rNew, nullptr) && rNew.squaredNorm() < res.cost) {
				const double newCost = rNew.squaredNorm();
				const double gain = res.cost - newCost;
				*x = xNew;
				res.cost = newCost;
				lambda = std::max(lambda * 0.2, 1e-12);
				improved = true;
				if (gain < 1e-14 * (1.0 + res.cost) || stepScaled.norm() < 1e-12) {
					f(*x, &r, &J);
					return res;
				}
				break;
			}
			lambda *= 10.0;
		}
		if (!improved)
			return res;
		if (!f(*x, &r, &J))
			return res;
	}
	return res;
}

} // namespace mocapi::fw::lm

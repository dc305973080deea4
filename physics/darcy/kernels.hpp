// Pointwise kernels of the steady Darcy problem  -div( K(x)/mu grad p ) = s(x)  (report eqs.
// 1.2.1.1-1.2.1.10 with a tensor permeability). Plain functions with PETSc's pointwise
// signature, so each can be called and tested on its own.
//
// Weak form (PetscDS convention, residual = int f0 phi + f1 . grad phi):
//   f1 = K grad p / mu,  f0 = -s,   Jacobian g3 = K / mu.
// Auxiliary field 0 is the permeability tensor per cell (P0): a = (kxx, kyy, kxy).
// Constant 0 is the viscosity mu [Pa s]; constant 1 the Neumann inflow flux q [m/s] on a label.
#pragma once
#include <petscsys.h>

namespace breakout::darcy {

inline void PermeabilityTensor(const PetscInt aOff[], const PetscScalar a[], PetscReal K[4]) {
  const PetscScalar* k = &a[aOff[0]];
  K[0] = PetscRealPart(k[0]);
  K[1] = K[2] = PetscRealPart(k[2]);
  K[3] = PetscRealPart(k[1]);
}

// f1 = K grad p / mu
inline void f1_p(PetscInt dim, PetscInt /*Nf*/, PetscInt /*NfAux*/, const PetscInt /*uOff*/[], const PetscInt uOff_x[],
                 const PetscScalar /*u*/[], const PetscScalar /*u_t*/[], const PetscScalar u_x[], const PetscInt aOff[],
                 const PetscInt /*aOff_x*/[], const PetscScalar a[], const PetscScalar /*a_t*/[],
                 const PetscScalar /*a_x*/[], PetscReal /*t*/, const PetscReal /*x*/[], PetscInt /*numConstants*/,
                 const PetscScalar constants[], PetscScalar f1[]) {
  PetscReal K[4];
  PermeabilityTensor(aOff, a, K);
  const PetscReal inv_mu = 1.0 / PetscRealPart(constants[0]);
  const PetscScalar* g = &u_x[uOff_x[0]];
  for (PetscInt i = 0; i < dim; ++i) {
    f1[i] = 0;
    for (PetscInt j = 0; j < dim; ++j) f1[i] += K[i * 2 + j] * g[j] * inv_mu;
  }
}

// g3 = K / mu  (the Jacobian of f1 with respect to grad p)
inline void g3_pp(PetscInt dim, PetscInt /*Nf*/, PetscInt /*NfAux*/, const PetscInt /*uOff*/[],
                  const PetscInt /*uOff_x*/[], const PetscScalar /*u*/[], const PetscScalar /*u_t*/[],
                  const PetscScalar /*u_x*/[], const PetscInt aOff[], const PetscInt /*aOff_x*/[], const PetscScalar a[],
                  const PetscScalar /*a_t*/[], const PetscScalar /*a_x*/[], PetscReal /*t*/, PetscReal /*u_tShift*/,
                  const PetscReal /*x*/[], PetscInt /*numConstants*/, const PetscScalar constants[], PetscScalar g3[]) {
  PetscReal K[4];
  PermeabilityTensor(aOff, a, K);
  const PetscReal inv_mu = 1.0 / PetscRealPart(constants[0]);
  for (PetscInt i = 0; i < dim; ++i)
    for (PetscInt j = 0; j < dim; ++j) g3[i * dim + j] = K[i * 2 + j] * inv_mu;
}

// Natural condition on a label: prescribed inflow flux q = -v.n = (K grad p / mu).n.
// From the weak form  int f1.grad phi - int_G f1.n phi = 0  the boundary term is  -q phi.
inline void f0_bd_inflow(PetscInt /*dim*/, PetscInt /*Nf*/, PetscInt /*NfAux*/, const PetscInt /*uOff*/[],
                         const PetscInt /*uOff_x*/[], const PetscScalar /*u*/[], const PetscScalar /*u_t*/[],
                         const PetscScalar /*u_x*/[], const PetscInt /*aOff*/[], const PetscInt /*aOff_x*/[],
                         const PetscScalar /*a*/[], const PetscScalar /*a_t*/[], const PetscScalar /*a_x*/[],
                         PetscReal /*t*/, const PetscReal /*x*/[], const PetscReal /*n*/[], PetscInt /*numConstants*/,
                         const PetscScalar constants[], PetscScalar f0[]) {
  f0[0] = -constants[1];
}

// Darcy velocity v = -K grad p / mu at a point, from the gradient and the cell's (kxx, kyy, kxy).
inline void Velocity(const PetscReal K[3], double mu, const PetscReal grad[2], PetscReal v[2]) {
  v[0] = -(K[0] * grad[0] + K[2] * grad[1]) / mu;
  v[1] = -(K[2] * grad[0] + K[1] * grad[1]) / mu;
}

}  // namespace breakout::darcy

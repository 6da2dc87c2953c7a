/* ../shared/bench/limit_simd.c with the computed-torque law instead of the proposed one: the C limit
   for ptsmc's CTC rows (benchmarks/bench_simd.py --laws compares them with it).
   The same batch layout (structure of arrays, rows in the inner loop, libmvec sin, the reference
   once per stage, OpenMP over row blocks) and the same arm (Table 2 scaled 1.0..1.1 across the
   rows, from q = (0.3, 0.4) at rest, RK4, 5 s). The law is data/gains.toml's [ctc]:
   tau = M^(q) (qd'' + kv e' + kp e) + N^(q, q') + F^(q') on the unscaled Table 2 model, evaluated
   at the measured state q + n, q' + n' with a held noise array n of zeros: a batch kernel that
   serves the noise scenario cannot share the law's sin/cos with the arm's (the compiler would, if
   the law read the true state).
   build: gcc -O3 -march=native -ffast-math -fopenmp -o limit_simd_ctc limit_simd_ctc.c -lm
   usage: OMP_NUM_THREADS=1 limit_simd_ctc N [dt]   (N rows; prints trajectory-steps/s) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <omp.h>
static const double m1=10,m2=1,L1=1,L2=1,v=.1,p=.1,kp=400,kv=40;
#define BLK 256
static inline double sgn(double x){return x>0.0?1.0:(x<0.0?-1.0:0.0);}
static inline void f(int n,const double*restrict rf,const double*restrict sc,const double*restrict nz,
                     const double*restrict x0,const double*restrict x1,const double*restrict x2,
                     const double*restrict x3,double*restrict d2,double*restrict d3){
  const double a1r=rf[0],a2r=rf[1],b1=rf[2],b2=rf[3],dd1=rf[4],dd2=rf[5];
  #pragma omp simd
  for(int i=0;i<n;i++){
    /* the law at the measured state */
    double m0=x0[i]+nz[4*i],mq=x1[i]+nz[4*i+1],mw1=x2[i]+nz[4*i+2],mw2=x3[i]+nz[4*i+3];
    double e1=a1r-m0,e2=a2r-mq,de1=b1-mw1,de2=b2-mw2;
    double u1=dd1+kv*de1+kp*e1,u2=dd2+kv*de2+kp*e2;
    double ms=sin(mq),mc=sin(mq+1.5707963267948966); /* not cos: gcc fuses sin+cos into a scalar sincos */
    double A=(m1+m2)*L1*L1+m2*L2*L2+2*m2*L1*L2*mc,B=m2*L2*L2+m2*L1*L2*mc,D=m2*L2*L2;
    double t1=A*u1+B*u2-m2*L1*L2*(2*mw1*mw2+mw2*mw2)*ms+v*mw1+p*sgn(mw1);
    double t2=B*u1+D*u2+m2*L1*L2*mw1*mw1*ms+v*mw2+p*sgn(mw2);
    /* the arm, as in limit_simd.c */
    double k=sc[i],M1=m1*k,M2=m2*k,l1=L1*k,l2=L2*k;
    double sq=sin(x1[i]),cq=sin(x1[i]+1.5707963267948966);
    double a=(M1+M2)*l1*l1+M2*l2*l2+2*M2*l1*l2*cq,b=M2*l2*l2+M2*l1*l2*cq,d=M2*l2*l2;
    double n1=-M2*l1*l2*(2*x2[i]*x3[i]+x3[i]*x3[i])*sq,n2=M2*l1*l2*x2[i]*x2[i]*sq;
    double r1=t1-n1-v*x2[i]-p*sgn(x2[i]),r2=t2-n2-v*x3[i]-p*sgn(x3[i]);
    double inv=1.0/(a*d-b*b);
    d2[i]=(d*r1-b*r2)*inv;d3[i]=(a*r2-b*r1)*inv;}
}
int main(int argc,char**argv){
  int N=argc>1?atoi(argv[1]):10000; double T=5,dt=argc>2?atof(argv[2]):1e-3; int steps=(int)(T/dt+.5);
  double*R=malloc(sizeof(double)*(size_t)steps*3*6);
  for(int k=0;k<steps;k++)for(int st=0;st<3;st++){double t=k*dt+(st==0?0:(st==1?dt/2:dt));
    double*r=R+((size_t)k*3+st)*6;r[0]=.3+.1*sin(t);r[1]=.3+.1*cos(t);r[2]=.1*cos(t);r[3]=-.1*sin(t);
    r[4]=-.1*sin(t);r[5]=-.1*cos(t);}
  double acc=0; double s=omp_get_wtime();
  #pragma omp parallel for reduction(+:acc) schedule(static)
  for(int j0=0;j0<N;j0+=BLK){
    int n=N-j0<BLK?N-j0:BLK;
    double sc[BLK],nz[4*BLK],q1[BLK],q2[BLK],w1[BLK],w2[BLK],y0[BLK],y1[BLK],y2[BLK],y3[BLK];
    double k1a[BLK],k1b[BLK],k2a[BLK],k2b[BLK],k3a[BLK],k3b[BLK],k4a[BLK],k4b[BLK];
    double k1q1[BLK],k1q2[BLK],k2q1[BLK],k2q2[BLK],k3q1[BLK],k3q2[BLK];
    for(int i=0;i<n;i++){sc[i]=1.0+0.1*(j0+i)/N;q1[i]=.3;q2[i]=.4;w1[i]=0;w2[i]=0;}
    for(int i=0;i<4*n;i++)nz[i]=argc>99?1.0:0.0; /* zeros the compiler cannot see */
    for(int k=0;k<steps;k++){const double*r=R+(size_t)k*18;
      f(n,r,sc,nz,q1,q2,w1,w2,k1a,k1b);
      #pragma omp simd
      for(int i=0;i<n;i++){k1q1[i]=w1[i];k1q2[i]=w2[i];y0[i]=q1[i]+dt/2*w1[i];y1[i]=q2[i]+dt/2*w2[i];y2[i]=w1[i]+dt/2*k1a[i];y3[i]=w2[i]+dt/2*k1b[i];}
      f(n,r+6,sc,nz,y0,y1,y2,y3,k2a,k2b);
      #pragma omp simd
      for(int i=0;i<n;i++){k2q1[i]=y2[i];k2q2[i]=y3[i];y0[i]=q1[i]+dt/2*y2[i];y1[i]=q2[i]+dt/2*y3[i];y2[i]=w1[i]+dt/2*k2a[i];y3[i]=w2[i]+dt/2*k2b[i];}
      f(n,r+6,sc,nz,y0,y1,y2,y3,k3a,k3b);
      #pragma omp simd
      for(int i=0;i<n;i++){k3q1[i]=y2[i];k3q2[i]=y3[i];y0[i]=q1[i]+dt*y2[i];y1[i]=q2[i]+dt*y3[i];y2[i]=w1[i]+dt*k3a[i];y3[i]=w2[i]+dt*k3b[i];}
      f(n,r+12,sc,nz,y0,y1,y2,y3,k4a,k4b);
      #pragma omp simd
      for(int i=0;i<n;i++){
        q1[i]+=dt/6*(k1q1[i]+2*k2q1[i]+2*k3q1[i]+y2[i]);q2[i]+=dt/6*(k1q2[i]+2*k2q2[i]+2*k3q2[i]+y3[i]);
        w1[i]+=dt/6*(k1a[i]+2*k2a[i]+2*k3a[i]+k4a[i]);w2[i]+=dt/6*(k1b[i]+2*k2b[i]+2*k3b[i]+k4b[i]);}}
    for(int i=0;i<n;i++)acc+=q1[i];}
  double el=omp_get_wtime()-s;
  printf("SIMD C RK4 CTC dt=%g threads=%d: %d rows x %g s in %.3f s -> %.3g trajectory-steps/s [chk %.6f]\n",
         dt,omp_get_max_threads(),N,T,el,(double)N*steps/el,acc/N);
  return 0;}
